# sim_hal: targets are added by its owner
