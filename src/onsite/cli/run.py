"""`onsite run`, `onsite scenarios`, `onsite knowledge show`."""
