# firmware: targets are added by its owner
