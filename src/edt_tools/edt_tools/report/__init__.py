"""Results and reports: JSON and tables, the report of a recorded transfer, of a campaign, the docs."""
