"""rcsim.model"""
