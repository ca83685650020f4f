"""rcsim.plotting"""
