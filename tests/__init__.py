"""The test suite: the repository-wide checks here, the tests of each package in its folder."""
