# baselines/: each baseline a Planner made of planner/ modules plus only what differs, each in its
# own namespace and target (spot::straight, spot::super, spot::sogm).
add_subdirectory(straight)   # spot::straight: flies the straight line (the floor)
add_subdirectory(super)      # spot::super: SUPER (Ren et al. 2025), super-1 and super-5
add_subdirectory(sogm)       # spot::sogm: wu2024ICRA (SOGM)
