"""Studies run by `fsi study NAME` (and `fsi bench`): each module has main(argv) -> int."""
