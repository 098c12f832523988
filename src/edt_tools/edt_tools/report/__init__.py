"""Reports: the plots and summary of a recorded transfer, a campaign's report, the generated
docs/parameters.md."""
