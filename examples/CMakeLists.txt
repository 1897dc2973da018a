# examples/: consumer/ and exposure_plugin/ are outside projects built against the INSTALLED
# package by tests/install (run by scripts/test.sh after installing). Nothing is built in-tree.
