# Sources of core/plan: target_sources(revisit_core PRIVATE ...) here.
