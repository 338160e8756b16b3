from landnav.cli import main

main()
