"""Teachers: the scripted oracle (and, later, the person in the browser)."""
