# Shared datasets. Each pipeline keeps its own entries in catalog_<pipeline>.yml.
