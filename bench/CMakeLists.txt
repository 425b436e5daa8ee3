# Benchmarks: executables here, run side by side with Python peers by bench/*.sh.
