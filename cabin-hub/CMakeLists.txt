# cabin-hub (issue 6)
