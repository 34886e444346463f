"""Reports: assembled result objects and figures for the command line and files."""
