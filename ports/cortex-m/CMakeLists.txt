# Firmware port for Cortex-M7 (QEMU mps2-an500).
