# comms: targets are added by its owner
