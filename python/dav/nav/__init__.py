"""Navigation learned from a teacher (thesis chapters 4-5): attention, context, planning,
localisation, the learned navigator and its on-line loop, routes to follow."""
