# mesh: see the module's issue; nothing built here yet.
