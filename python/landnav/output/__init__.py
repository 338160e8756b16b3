"""What a run hands over: the results folder (``results``: written and read back), its tables
(``summary``), map formats (``export``) and the self-contained HTML report (``report``)."""
