# LCM transport helpers (added below).
