"""The package as a whole: the rooms' import rule, lint, package.xml, the config files."""
