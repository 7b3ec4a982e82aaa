# hal: targets are added by its owner
