// Negative control for the no-heap link: a new-expression reaches malloc through the library's
// operator new, so this image must NOT link.
int main() {
  int* volatile p = new int(3);
  return *p == 3 ? 0 : 1;
}
