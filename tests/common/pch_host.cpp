// Holds the tests' precompiled header (tests/CMakeLists.txt); does nothing.
int main() { return 0; }
