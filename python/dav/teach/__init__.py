"""Teachers and teaching: the scripted oracle, the teaching session with its web UI, and the
recordings of sessions."""
