"""The wire: key expressions, versioned messages, Zenoh sessions, step events, who is live."""
