#!/usr/bin/python3
"""Quick look at pardem-mpi time series (pardem_tools/quicklook.py).
usage: tools/plot_timeseries.py RUN/timeseries.h5 [more.h5 ...] -o out.png [--triaxial] [--axis z]"""
from pardem_tools.quicklook import main  # tools/pardem_tools: Python puts a script's folder first on sys.path

main()
