# Sources of core/explore: target_sources(revisit_core PRIVATE ...) here.
