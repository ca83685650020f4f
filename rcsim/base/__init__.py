"""rcsim.base"""
