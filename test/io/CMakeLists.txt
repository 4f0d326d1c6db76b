# Tests of mesh/cloud I/O
