# Host port. Sub-targets are added by their own lists.
