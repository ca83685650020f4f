"""rcsim.sim"""
