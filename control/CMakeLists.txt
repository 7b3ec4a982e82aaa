# control: targets are added by its owner
