# seat-agent tests
