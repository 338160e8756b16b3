"""Many runs: fleets of drives on Dask (``batch``), Monte-Carlo outage studies (``study``),
GNSS-outage experiments on one drive (``outage``) and withholding scores (``score``). Every run
goes through :func:`landnav.processing.pipeline.run`."""
