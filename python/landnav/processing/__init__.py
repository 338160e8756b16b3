"""From checked inputs to a solution: standstill detection and preprocessing
(``preprocess``), initial alignment, free-inertial mechanization (``mechanize``), the Rust
filter and smoother (``integrate``), and the one run path every command uses (``pipeline``)."""
