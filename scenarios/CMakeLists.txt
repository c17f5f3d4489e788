# scenarios: filled in by its issue.
