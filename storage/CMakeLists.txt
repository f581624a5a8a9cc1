# storage (issue 6)
