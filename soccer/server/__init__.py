"""The soccer server: one `Game` behind TCP ports, for agents in separate processes (`soccer serve`)."""
