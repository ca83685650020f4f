"""rcsim.io"""
