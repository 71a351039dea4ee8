# colmap_bridge: see the module's issue; nothing built here yet.
