"""judder.model"""
