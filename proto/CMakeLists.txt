# proto (issue 6)
