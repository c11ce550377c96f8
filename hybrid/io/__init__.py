"""Output: summary.json, series.csv, VTU particles, XDMF fields, figures, progress."""
