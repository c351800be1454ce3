// Control for the test harness: main's return value must become QEMU's exit status, or a
// failing firmware test could pass. The ctest expects status 7.
int main() { return 7; }
