"""Data files of our own: Etkin & Reid 747 derivatives, flight conditions."""
