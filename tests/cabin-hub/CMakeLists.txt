# tests for cabin-hub
