"""Run-time re-planning: hand-over, idle robots taking queued work, and scouts' sightings."""
