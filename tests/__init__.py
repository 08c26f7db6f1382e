"""The tests, a package tree: helpers are imported as ``tests.helpers`` or relatively (no
sys.path changes); pytest imports the test modules by their package names."""
