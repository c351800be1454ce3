# Sources of core/map: target_sources(revisit_core PRIVATE ...) here.
