"""The in-process flight engine and what a flight gives: its results, their JSON and tables, the
errors on the truth."""
