"""The highway domain: highway-env driving (paper §5.3, Table 3)."""
