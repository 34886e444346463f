"""The command line's console: rich consoles on stdout and stderr, one-line escaping, JSON and progress bars.

:mod:`~smqtool.report.console.streams` holds the two consoles, :func:`~smqtool.report.console.streams.one_line`
/ :func:`~smqtool.report.console.streams.safe`, :func:`~smqtool.report.console.streams.print_json` and
:func:`~smqtool.report.console.streams.print_inputs`; :mod:`~smqtool.report.console.progress` the progress bars
on a terminal's stderr. ``smqtool.cli._common`` re-exports them for the commands.
"""
