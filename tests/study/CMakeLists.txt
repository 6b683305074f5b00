# Tests of this stage.
