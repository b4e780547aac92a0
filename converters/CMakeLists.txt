# converters
