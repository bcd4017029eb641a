"""Tests of the scripts in tools/ (the test summary, check_fri, the vendors' messages)."""
