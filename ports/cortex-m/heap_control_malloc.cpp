// Negative control for the no-heap link (see CMakeLists.txt): calls malloc, so it must NOT link.
#include <cstdlib>

int main() {
  void* volatile p = std::malloc(16);
  return p == nullptr ? 1 : 0;
}
