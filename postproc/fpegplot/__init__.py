"""fpegplot: plots and summaries of fpeg's output files.

One module per subcommand of `fpeg-plot` (map, trace, phase, opt, summary);
files.py reads fpeg's files, units.py converts SI to display units,
figure.py holds the figure size, style and output-path rules."""

__version__ = "0.1.0"
