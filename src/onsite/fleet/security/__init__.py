"""A secure fleet: its certificate authority, certificates, access control and the owner's token."""
