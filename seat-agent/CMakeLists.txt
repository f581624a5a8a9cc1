# seat-agent: sensing (issue 4), control and safety (issue 5), the seat-agent process.
