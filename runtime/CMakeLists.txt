# pshield::runtime: filled by its own issue (see docs/roadmap.md). Until then an
# interface target, so that dependants link the final name from the start.
add_library(pshield_runtime INTERFACE)
add_library(pshield::runtime ALIAS pshield_runtime)
target_link_libraries(pshield_runtime INTERFACE pshield::synth)
