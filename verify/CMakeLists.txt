# pshield::verify: filled by its own issue (see docs/roadmap.md). Until then an
# interface target, so that dependants link the final name from the start.
add_library(pshield_verify INTERFACE)
add_library(pshield::verify ALIAS pshield_verify)
target_link_libraries(pshield_verify INTERFACE pshield::synth)
