"""pytest plugin placeholder module (filled by the replay issue)."""
