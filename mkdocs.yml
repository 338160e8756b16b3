site_name: landnav
site_description: Land-vehicle INS/GNSS post-processing with an honest error figure
repo_url: https://example.invalid/landnav
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Your own drive, step by step: own-drive.md
  - Files and the command line: formats.md
  - Configuration reference: configuration.md
  - Outputs: outputs.md
  - Processing: processing.md
  - Real drives and honest error figures: real-drives.md
  - Sensor characterisation: characterisation.md
  - Fleets and Monte-Carlo studies: fleets.md
  - The 2004 study: thesis.md
  - The simulator: simulator.md
  - Benchmarks: benchmarks.md
  - All figures: figures.md
  - Troubleshooting: troubleshooting.md
  - Known limitations: limitations.md
  - Architecture: architecture.md
