"""Online edge controller: sensors (validation), runtime (decisions), adapt (bounded fine-tuning), state."""
