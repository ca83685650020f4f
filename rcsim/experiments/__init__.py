"""rcsim.experiments"""
