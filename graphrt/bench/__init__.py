"""`graphrt bench`: the reference crowd graph and its measurements (docs/performance.md)."""
