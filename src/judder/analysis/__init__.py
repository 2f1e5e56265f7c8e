"""judder.analysis"""
