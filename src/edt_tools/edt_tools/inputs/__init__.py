"""What users give: scenario files (and the shipped ones), their bounds, output paths."""
