"""Navigation learned from a teacher (thesis chapter 5): attention, context, planning."""
