# The JSON form of the results (the CLI's --json objects) and their provenance.
whirl_add_test(test_json test_json.cpp)
