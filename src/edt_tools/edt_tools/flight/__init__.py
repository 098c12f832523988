"""The in-process flight engine and what a flight gives (results, errors on the truth)."""
