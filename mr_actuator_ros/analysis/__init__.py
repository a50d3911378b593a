"""analysis: metrics (RMSE with the settle window) and plots, shared by offline runs and bags."""
