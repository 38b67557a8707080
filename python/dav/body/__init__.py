"""The body: models of Dav's mechanics (thesis chapter 2)."""
