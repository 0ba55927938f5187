# pshield::synth: filled by its own issue (see docs/roadmap.md). Until then an
# interface target, so that dependants link the final name from the start.
add_library(pshield_synth INTERFACE)
add_library(pshield::synth ALIAS pshield_synth)
target_link_libraries(pshield_synth INTERFACE pshield::models)
