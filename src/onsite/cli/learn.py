"""`onsite learn`: learn each robot's on-site knowledge (spatial concepts)."""
