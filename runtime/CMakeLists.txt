# The dependency-free edge runtime (quantized model loader and fixed-point renderer).
# Built by the runtime issue; see docs/aamq-format.md once it lands.
