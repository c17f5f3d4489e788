# baselines/: each baseline a Planner made of planner/ modules plus only what differs.
add_subdirectory(straight)   # spot::straight: flies the straight line (the floor)
add_subdirectory(super)      # SUPER (Ren et al. 2025), super-1 and super-5
add_subdirectory(sogm)       # wu2024ICRA (SOGM)
